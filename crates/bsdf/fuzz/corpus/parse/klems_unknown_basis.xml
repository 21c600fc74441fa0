<?xml version="1.0" encoding="UTF-8"?>
<WindowElement xmlns="http://windows.lbl.gov" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:schemaLocation="http://windows.lbl.gov BSDF-v1.4.xsd">
	<WindowElementType>System</WindowElementType>
	<Optical>
		<Layer>
			<Material>
				<Name>Name</Name>
				<Manufacturer>Manufacturer</Manufacturer>
				<DeviceType>Other</DeviceType>
				<Thickness unit="meter">0.0</Thickness>
				<Width unit="meter">0.1</Width>
				<Height unit="meter">0.1</Height>
			</Material>
			<DataDefinition>
				<IncidentDataStructure>Columns</IncidentDataStructure>
				<AngleBasis>
					<AngleBasisName>LBNL/Klems Eighth</AngleBasisName>
					<AngleBasisBlock>
						<Theta>0.000000</Theta>
						<nPhis>1</nPhis>
						<ThetaBounds>
							<LowerTheta>0.000000</LowerTheta>
							<UpperTheta>5.000000</UpperTheta>
						</ThetaBounds>
					</AngleBasisBlock>
					<AngleBasisBlock>
						<Theta>10.000000</Theta>
						<nPhis>8</nPhis>
						<ThetaBounds>
							<LowerTheta>5.000000</LowerTheta>
							<UpperTheta>15.000000</UpperTheta>
						</ThetaBounds>
					</AngleBasisBlock>
					<AngleBasisBlock>
						<Theta>20.000000</Theta>
						<nPhis>16</nPhis>
						<ThetaBounds>
							<LowerTheta>15.000000</LowerTheta>
							<UpperTheta>25.000000</UpperTheta>
						</ThetaBounds>
					</AngleBasisBlock>
					<AngleBasisBlock>
						<Theta>30.000000</Theta>
						<nPhis>20</nPhis>
						<ThetaBounds>
							<LowerTheta>25.000000</LowerTheta>
							<UpperTheta>35.000000</UpperTheta>
						</ThetaBounds>
					</AngleBasisBlock>
					<AngleBasisBlock>
						<Theta>40.000000</Theta>
						<nPhis>24</nPhis>
						<ThetaBounds>
							<LowerTheta>35.000000</LowerTheta>
							<UpperTheta>45.000000</UpperTheta>
						</ThetaBounds>
					</AngleBasisBlock>
					<AngleBasisBlock>
						<Theta>50.000000</Theta>
						<nPhis>24</nPhis>
						<ThetaBounds>
							<LowerTheta>45.000000</LowerTheta>
							<UpperTheta>55.000000</UpperTheta>
						</ThetaBounds>
					</AngleBasisBlock>
					<AngleBasisBlock>
						<Theta>60.000000</Theta>
						<nPhis>24</nPhis>
						<ThetaBounds>
							<LowerTheta>55.000000</LowerTheta>
							<UpperTheta>65.000000</UpperTheta>
						</ThetaBounds>
					</AngleBasisBlock>
					<AngleBasisBlock>
						<Theta>70.000000</Theta>
						<nPhis>16</nPhis>
						<ThetaBounds>
							<LowerTheta>65.000000</LowerTheta>
							<UpperTheta>75.000000</UpperTheta>
						</ThetaBounds>
					</AngleBasisBlock>
					<AngleBasisBlock>
						<Theta>82.500000</Theta>
						<nPhis>12</nPhis>
						<ThetaBounds>
							<LowerTheta>75.000000</LowerTheta>
							<UpperTheta>90.000000</UpperTheta>
						</ThetaBounds>
					</AngleBasisBlock>
				</AngleBasis>
		</DataDefinition>
<WavelengthData>
<LayerNumber>System</LayerNumber>
<Wavelength unit="Integral">Visible</Wavelength>
<SourceSpectrum>CIE Illuminant D65 1nm.ssp</SourceSpectrum>
<DetectorSpectrum>ASTM E308 1931 Y.dsp</DetectorSpectrum>
<WavelengthDataBlock>
<WavelengthDataDirection>Transmission Front</WavelengthDataDirection>
<ColumnAngleBasis>LBNL/Klems Eighth</ColumnAngleBasis>
<RowAngleBasis>LBNL/Klems Eighth</RowAngleBasis>
<ScatteringDataType>BTDF</ScatteringDataType>
<ScatteringData>
420</ScatteringData>
</WavelengthDataBlock>
</WavelengthData>
</Layer>
</Optical>
</WindowElement>
